"""The user docs name every node parameter of config/parameters.yaml, in the
row of its node in docs/ros-interface.md's parameter table."""
import yaml

from scenario_fixtures import REPO


def test_the_parameter_table_names_every_parameter_of_every_node():
    schema = yaml.safe_load((REPO / 'config' / 'parameters.yaml').read_text())
    rows = {line.split('|')[1].strip().split()[0].strip('`'): line
            for line in (REPO / 'docs' / 'ros-interface.md').read_text().splitlines()
            if line.startswith('| `') and line.split('|')[1].strip().split()[0].strip('`')
            in schema}
    assert set(rows) == set(schema)
    missing = {node: [name for name in params if f'`{name}`' not in rows[node]]
               for node, params in schema.items()}
    assert missing == {node: [] for node in schema}, missing
