"""The ECU's tuning: gains, thresholds and limits of every part, one TOML file loaded into frozen dataclasses; a
bad file names the file and the key. Each part declares its own section's dataclass next to its code
(estimation, reference, afs, esp, the modes, ABS, conditioning, plausibility ...); this module assembles them.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from typedtoml import bounds, load, resolve

from .abs import AbsTuning
from .afs import AfsTuning
from .authority import AuthorityTuning
from .conditioning import RangeLimits
from .esp import EspTuning
from .estimation import Estimation
from .friction import FrictionTuning
from .modes.allocation import AllocationTuning
from .modes.integrated import IntegratedTuning
from .plausibility import PlausibilityTuning
from .reference import Reference
from .split import SplitTuning
from .traction import TractionTuning

HERE = Path(__file__).parent
TUNING_DIR = HERE / "tuning"


@dataclass(frozen=True)
class Tuning:
    name: str
    period_s: float = field(metadata=bounds(gt=0.0005, le=0.1, doc="the ECU's fixed cycle"))
    estimation: Estimation
    reference: Reference
    afs: AfsTuning
    esp: EspTuning
    integrated: IntegratedTuning
    allocation: AllocationTuning
    abs: AbsTuning = AbsTuning()
    authority: AuthorityTuning = AuthorityTuning()
    split: SplitTuning = SplitTuning()
    friction: FrictionTuning = FrictionTuning()
    traction: TractionTuning = TractionTuning()
    ranges: RangeLimits = RangeLimits()
    plausibility: PlausibilityTuning = PlausibilityTuning()
    fault_fade_s: float = field(default=0.3, metadata=bounds(gt=0, doc="commands ramp to zero over this on a"
                                                                        " fault"))


def load_tuning(name_or_path: str | Path = "default", overrides: dict | None = None) -> Tuning:
    return load(Tuning, resolve(name_or_path, TUNING_DIR, "tuning"), overrides)
