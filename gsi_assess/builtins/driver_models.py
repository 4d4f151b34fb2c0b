"""Built-in driver models ``advice_follower`` and ``follower_share`` (:mod:`gsi_assess.driver.models`)."""

from __future__ import annotations

from gsi_assess import hookimpl
from gsi_assess.builtins import described
from gsi_assess.contract import DriverModelSpec
from gsi_assess.driver.models import (
    AdviceFollowerParams,
    FollowerShareParams,
    build_advice_follower,
    build_follower_share,
)

_DESCRIBED = described(__name__, "driver_model")


@hookimpl
def gsi_assess_driver_models():
    return [
        DriverModelSpec("advice_follower", AdviceFollowerParams, build_advice_follower, _DESCRIBED["advice_follower"]),
        DriverModelSpec("follower_share", FollowerShareParams, build_follower_share, _DESCRIBED["follower_share"]),
    ]
