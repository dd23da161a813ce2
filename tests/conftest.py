"""Shared fixtures: an isolated ROS domain per test (see ros_harness)."""
from __future__ import annotations

import os

import pytest
from domain_coordinator import domain_id

from ros_harness import RosDomain

# The test process's own nodes must stay on this host too (read at rclpy.init).
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture
def ros_domain():
    with domain_id() as did:
        env = dict(os.environ, ROS_DOMAIN_ID=str(did),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
        env.pop('ROS_STATIC_PEERS', None)
        domain = RosDomain(domain_id=did, env=env)
        try:
            yield domain
        finally:
            domain.close()


_PLANS: dict = {}


@pytest.fixture(scope='session')
def planned():
    """Plans of shipped scenarios, made once per test session:
    ``planned(name, **planner_overrides) -> (scenario, plan)``."""
    from scenario_fixtures import SCENARIOS
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario

    def get(name, **overrides):
        key = (name, tuple(sorted(overrides.items())))
        if key not in _PLANS:
            scenario = load_scenario(SCENARIOS / f'{name}.yaml')
            config = PlannerConfig(**{'time_limit': 300.0, **overrides})
            _PLANS[key] = (scenario, plan_scenario(scenario, config).plan)
        return _PLANS[key]
    return get
