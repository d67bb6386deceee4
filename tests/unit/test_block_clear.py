"""When a run may end with the block still rolling on the uphill ground ("clear", impact/runner.py)."""

from types import SimpleNamespace

import numpy as np
import pytest

from embank_design.config import CaseSpec
from embank_design.impact.runner import REST_FRACTION, block_clear

CASE = CaseSpec()          # Meano: impact at 3.0 m on a 67° uphill face
SIZE_M = 1.0
MASS = 200.0               # [kg/m]
E_IN = 1.0e5               # [J/m]


def _model(x, y, vx=0.0, vy=0.0, w=0.0, others_J=0.0):
    c = SimpleNamespace(x=np.array([x]), y=np.array([y]), vx=np.array([vx]), vy=np.array([vy]),
                        w=np.array([w]), m=np.array([MASS]), I=np.array([MASS * SIZE_M**2 / 6.0]))
    ke = 0.5 * MASS * (vx**2 + vy**2) + 0.5 * c.I[0] * w**2 + others_J
    return SimpleNamespace(clumps=c, g=9.81, kinetic_energy=lambda: ke)


def test_a_slow_block_on_the_uphill_ground_with_the_embankment_at_rest_is_clear():
    assert block_clear(_model(-2.0, 0.5, vx=-1.0), CASE, 0, SIZE_M, E_IN)


@pytest.mark.parametrize("why, model", [
    # at 1 m/s the energy height is 0.55 m, below 3.0 - 1.0 = 2.0 m; at 6 m/s 0.5 + 1.83 = 2.33 m: it could come back
    ("fast enough to reach the footprint again", _model(-2.0, 0.5, vx=-6.0)),
    ("spinning fast enough (spin counts as height too)", _model(-2.0, 0.5, w=30.0)),
    ("in the crater: inside the uphill face line", _model(CASE.embankment.geometry.uphill_face_x(3.0) + 0.1, 3.0)),
    ("the embankment still moving", _model(-2.0, 0.5, others_J=2.0 * REST_FRACTION * E_IN)),
])
def test_not_clear(why, model):
    assert not block_clear(model, CASE, 0, SIZE_M, E_IN), why
