"""The mode registry against the DBC: the value table and the signal's range must carry every mode."""
import cantools
import pytest

from dbc.codec import DBC_PATH, load_database
from ecu import modes
from ecu.modes import MODES, check_against_dbc, mode_class, mode_index
from ecu.modes.base import Demand, Mode


def edited_db(tmp_path, *pairs: str):
    text = DBC_PATH.read_text()
    for old, new in zip(pairs[::2], pairs[1::2]):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "edited.dbc"
    path.write_text(text.replace(old, new))
    return cantools.database.load_file(str(path), strict=True)


def test_modes_follow_the_dbc_value_table():
    table = {s.name: s for s in load_database().get_message_by_name("ECU_Status").signals}["EcuMode"].choices
    assert MODES == tuple(str(table[k]) for k in sorted(table))
    assert [mode_index(m) for m in MODES] == sorted(int(k) for k in table)
    for m in MODES:
        assert mode_class(m).name == m


def test_a_mode_the_dbc_range_cannot_carry_is_an_error(tmp_path):
    class Turbo(Mode):
        name = "turbo"

        def step(self, s):
            return Demand()

    db = edited_db(tmp_path, '5 "allocation" ;', '5 "allocation" 6 "turbo" ;', "12|4@1+ (1,0) [0|15]",
                   "12|4@1+ (1,0) [0|5]")
    with pytest.raises(ImportError, match=r"range \[0\|5\] cannot carry mode\(s\) turbo"):
        check_against_dbc(modes.CLASSES + (Turbo,), db)


def test_a_mode_missing_from_the_value_table_is_an_error(tmp_path):
    db = edited_db(tmp_path, ' 5 "allocation" ;', ' ;')
    with pytest.raises(ImportError, match="value table names"):
        check_against_dbc(db=db)


def test_unknown_mode_name():
    with pytest.raises(ValueError, match="'turbo' is not one of none, afs"):
        mode_class("turbo")
