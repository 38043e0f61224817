"""The race state as a value (kernel.state): written and read back, and a snapshot of another layline refused."""

import numpy as np
import pytest

from layline.crew.navstate import N_NAV_STATE
from layline.debrief.session import load_state, save_state
from layline.errors import ConfigError
from layline.kernel.state import new_fleet_state
from layline.yacht import dynamics as dyn


def _state(interacting=False):
    return new_fleet_state([np.zeros(dyn.NSTATE)] * 2, [np.zeros(dyn.NCMD)] * 2, [1, 1], 5,
                           interacting=interacting)


@pytest.mark.parametrize("interacting", [False, True])
def test_a_state_written_and_read_back_is_the_same(tmp_path, interacting):
    s = _state(interacting)
    assert load_state(save_state(s, tmp_path / "s.npz")).equals(s)


def test_a_snapshot_whose_navigator_state_is_a_slot_short_is_refused_by_name(tmp_path):
    """Written by a layline whose navigator kept one slot fewer (as before NS_AVOID_LEG): the compiled kernel
    would read and write past each boat's row."""
    arrays = _state().arrays()
    arrays["NS"] = arrays["NS"][:, :-1]
    p = tmp_path / "old.npz"
    np.savez_compressed(p, **arrays)
    n = N_NAV_STATE
    with pytest.raises(ConfigError, match=rf"NS has shape \(2, {n - 1}\): expected \(2, {n}\)"):
        load_state(p)
