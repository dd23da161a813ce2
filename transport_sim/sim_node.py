"""The ``sim`` node: the MuJoCo stand-in for the hardware.

Built so far: parameters and the scenario. The MuJoCo model and stepping are
not built yet: this node publishes no state and no /clock.
"""
from __future__ import annotations

import sys

from rclpy.node import Node

from transport_common.resources import resolve_scenario
from transport_common.ros.node_params import declare_parameters
from transport_common.ros.runner import run_node
from transport_common.scenario import load_scenario


class SimNode(Node):
    """Loads the scenario the simulation will be generated from."""

    def __init__(self):
        super().__init__('sim')
        params = declare_parameters(self, 'sim')
        self.scenario = load_scenario(resolve_scenario(params['scenario']))
        self.get_logger().info(
            f'scenario {self.scenario.name!r}: {self.scenario.n_robots} robots; '
            'the MuJoCo simulation is not built yet, so no state or /clock is published')


def main(args=None) -> None:
    sys.exit(run_node('sim', SimNode, args=args))


if __name__ == '__main__':
    main()
