"""What crosses the ECU's boundary and what it logs, declared once, in SI units: conditioned sensor inputs in;
actuator commands, fault flags and the cycle's log out. Each quantity carries its unit and how it shows in the
recording and which DBC signal carries it (common.layout.value); ecu.csv's columns, the recording's entities and
the wire table (ecu.wire) derive from these declarations. The log is a slotted dataclass, so a misspelt field is an error, not a silently dropped key.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from common.layout import View, columns_of, fields_of, value
from common.wheels import WHEELS

EST, REF, ERR, ACT, DEC, MOM, CMD = ("ecu/estimate", "ecu/reference", "ecu/error", "ecu/active", "ecu/decision",
                                     "ecu/moment", "ecu/commands")


@dataclass(frozen=True)
class Inputs:
    t: float
    wheel_speed: tuple[float, float, float, float] = value("m/s", "wheel speeds (fl, fr, rl, rr)", wheels=True,
                                                           signal="ESC_WheelSpeeds.WhlSpd_{W}")
    yaw_rate: float = value("rad/s", "yaw-rate sensor", signal="ESC_Dynamics.YawRate")
    lat_accel: float = value("m/s^2", "lateral accelerometer (specific force, body y)", signal="ESC_Dynamics.LatAccel")
    long_accel: float = value("m/s^2", "longitudinal accelerometer", signal="ESC_Dynamics.LongAccel")
    handwheel: float = value("rad", "handwheel angle", signal="ESC_Driver.SteeringWheelAngle")
    master_pressure: float = value("Pa", "master-cylinder pressure", signal="ESC_Driver.MasterCylPressure")
    sensor_counter: int = 0                 # alive counter of the echoed sensor frame, echoed in the commands
    timeout: bool = False                   # a sensor frame is missing beyond its timeout
    e2e_error: bool = False                 # the latest sensor frame failed its CRC or counter check
    invalid: frozenset = frozenset()        # the fields whose sensor says (quality bit) they are not valid


@dataclass(frozen=True)
class Faults:
    timeout: bool = value("-", "a sensor message is missing beyond its timeout",
                          View("ecu/faults/timeout", "input timeout", unit="0/1"), False,
                          signal="ECU_Status.FaultSensorTimeout")
    e2e: bool = value("-", "a sensor frame failed its CRC or sequence check",
                      View("ecu/faults/e2e", "E2E error", unit="0/1"), False, signal="ECU_Status.FaultSensorE2E")
    range: bool = value("-", "a sensor value is out of range or implausible",
                        View("ecu/faults/range", "implausible input", unit="0/1"), False,
                        signal="ECU_Status.FaultSensorRange")
    plausibility: bool = value("-", "a sensor disagrees with the others (ecu.plausibility); latched",
                               View("ecu/faults/plausibility", "implausible sensor", unit="0/1"), False,
                               signal="ECU_Status.FaultSensorPlausibility")

    @property
    def any(self) -> bool:
        """Faults that stop control; an E2E error only flags (the bad frame was ignored, the last good one
        stands until its timeout)."""
        return self.timeout or self.range


@dataclass(frozen=True)
class Commands:
    afs_cmd: float = value("rad", "corrective road-wheel angle", View(f"{CMD}/afs", "AFS angle, command"),
                           signal="ECU_AfsCmd.AfsAngleReq")
    pressure_cmd: tuple[float, float, float, float] = value("Pa", "wheel-pressure targets, absolute", View(
        CMD + "/pressure/{w}", "pressure request {w}"), wheels=True, signal="ECU_BrakeCmd.PressReq_{W}")
    pressure_ctl: tuple[float, float, float, float] = value("-", "1 where the ECU controls the wheel's pressure",
                                                            wheels=True, signal="ECU_BrakeCmd.PressCtl_{W}")


@dataclass(slots=True)
class CycleLog:
    """What one ECU cycle logs besides its commands and faults (zero where a part did not run)."""
    speed_est: float = value("m/s", "vehicle speed estimate", View(f"{EST}/speed", "speed, estimate"))
    beta_est: float = value("rad", "sideslip estimate", View(f"{EST}/sideslip", "sideslip, estimate"),
                            signal="ECU_Status.BetaEst")
    beta_model: float = value("rad", "single-track model's sideslip", View(f"{EST}/sideslip_model", "sideslip, model"))
    beta_rate_est: float = value("rad/s", "sideslip rate", View(f"{EST}/sideslip_rate", "sideslip rate, estimate"))
    ref_yaw_rate: float = value("rad/s", "desired yaw rate", View(f"{REF}/yaw_rate", "yaw rate, desired"),
                                signal="ECU_Status.RefYawRate")
    yaw_error: float = value("rad/s", "yaw rate minus desired", View(f"{ERR}/yaw_rate", "yaw-rate error"))
    yaw_accel_est: float = value("rad/s^2", "yaw acceleration, filtered",
                                 View(f"{EST}/yaw_accel", "yaw acceleration, estimate"))
    lat_accel_cg: float = value("m/s^2", "lateral acceleration at the CG, roll-corrected",
                                View(f"{EST}/lat_accel", "lateral acceleration at CG"))
    rear_slip_est: float = value("rad", "rear slip angle", View(f"{EST}/rear_slip", "rear slip angle, estimate"))
    model_trust: float = value("-", "pull towards the model estimate", View(f"{EST}/model_trust", "model trust"))
    beta_bound: float = value("rad", "sideslip bound", View(f"{REF}/sideslip_bound/upper", "sideslip bound"))
    road_wheel_driver: float = value("rad", "driver's road-wheel angle",
                                     View(f"{REF}/road_wheel_driver", "road-wheel angle, driver"))
    afs_target: float = value("rad", "AFS angle the mode asks for", View(f"{DEC}/afs_target", "AFS target"))
    yaw_moment: float = value("N m", "yaw moment given to the brakes", View(f"{MOM}/brakes", "yaw moment by brakes"),
                              signal="ECU_Status.YawMomentReq")
    oversteer: float = value("-", "oversteer detected", View(f"{DEC}/oversteer", "oversteer", unit="0/1"),
                             signal="ECU_Status.Oversteer")
    understeer: float = value("-", "understeer detected", View(f"{DEC}/understeer", "understeer", unit="0/1"),
                              signal="ECU_Status.Understeer")
    afs_active: float = value("-", "the AFS intervenes", View(f"{ACT}/afs", "AFS active", unit="0/1"),
                              signal=("ECU_AfsCmd.AfsCmd_AfsActive", "ECU_Status.Status_AfsActive"))
    esp_active: float = value("-", "the ESP intervenes", View(f"{ACT}/esp", "ESP active", unit="0/1"),
                              signal=("ECU_AfsCmd.AfsCmd_EspActive", "ECU_Status.Status_EspActive"))
    afs_authority: float = value("-", "front-axle lateral authority",
                                 View(f"{DEC}/afs_authority", "front-axle authority"))
    moment_total: float = value("N m", "yaw-moment demand", View(f"{MOM}/total", "yaw moment demand"))
    moment_afs: float = value("N m", "yaw moment credited to the AFS", View(f"{MOM}/afs", "yaw moment by AFS"))
    front_slip_est: float = value("rad", "front slip angle", View(f"{EST}/front_slip", "front slip angle, estimate"))
    slip_est_0: float = value("-", "wheel slip estimate, fl", View(f"{EST}/wheel_slip/fl", "wheel slip, estimate fl"))
    slip_est_1: float = value("-", "wheel slip estimate, fr", View(f"{EST}/wheel_slip/fr", "wheel slip, estimate fr"))
    slip_est_2: float = value("-", "wheel slip estimate, rl", View(f"{EST}/wheel_slip/rl", "wheel slip, estimate rl"))
    slip_est_3: float = value("-", "wheel slip estimate, rr", View(f"{EST}/wheel_slip/rr", "wheel slip, estimate rr"))
    mu_est: float = value("-", "road friction, estimate", View(f"{EST}/friction", "friction, estimate"))
    mu_confidence: float = value("-", "the friction estimate's confidence, 0..1",
                                 View(f"{EST}/friction_confidence", "friction confidence"))
    abs_active: float = value("-", "ABS controls a wheel", View(f"{ACT}/abs", "ABS active", unit="0/1"))
    fault: float = value("-", "the cycle ran the fault path")
    implausible: float = value("-", "the sensors found implausible, one bit each in ecu.plausibility.SENSOR_BITS"
                                    " order (0: none)", View("ecu/faults/implausible_sensors", "implausible sensors"))


@dataclass(frozen=True)
class Outputs:
    commands: Commands
    faults: Faults
    degraded: bool
    sensor_counter: int
    log: CycleLog

    def fields(self, log_names: tuple[str, ...] | None = None) -> dict[str, float]:
        """Every output quantity by its field name (per-wheel ones as name_fl ...), for the wire; of the log's
        quantities only `log_names` if given."""
        c, f = self.commands, self.faults
        out = {"afs_cmd": c.afs_cmd, **{n: p for n, p in zip(PRESSURE_FIELDS, c.pressure_cmd)},
               **{f"pressure_ctl_{w}": k for w, k in zip(WHEELS, c.pressure_ctl)},
               "degraded": self.degraded, "sensor_counter": self.sensor_counter}
        out.update((f"fault_{name}", getattr(f, name)) for name in FAULT_NAMES)
        out.update((name, getattr(self.log, name)) for name in (LOG_NAMES if log_names is None else log_names))
        return out


FAULT_NAMES = tuple(f.name for f in fields_of(Faults))
LOG_NAMES = tuple(f.name for f in dataclasses.fields(CycleLog))
COMMAND_COLUMNS = columns_of(Commands)
PRESSURE_FIELDS = tuple(f"pressure_cmd_{w}" for w in WHEELS)
