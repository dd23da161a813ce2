"""The install tree is what `ros2 run` and `ros2 launch` resolve (via ament_index_python)."""
import os

from ament_index_python.packages import (
    get_package_prefix,
    get_package_share_directory,
    get_resource,
)


def test_package_is_registered_in_the_ament_index():
    content, prefix = get_resource('packages', 'coop_transport')
    assert os.path.isdir(prefix)
    content, _ = get_resource('packages', 'transport_msgs')
    assert get_resource('rosidl_interfaces', 'transport_msgs')[0].count('msg/CellPlan.msg') == 1


def test_executables_where_ros2_run_finds_them():
    # ros2run: <prefix>/lib/<package>/<executable>, a file with the executable bit.
    lib = os.path.join(get_package_prefix('coop_transport'), 'lib', 'coop_transport')
    for exe in ('planner', 'robot', 'sim'):
        path = os.path.join(lib, exe)
        assert os.path.isfile(path) and os.access(path, os.X_OK), path


def test_share_holds_manifest_launch_and_config():
    share = get_package_share_directory('coop_transport')
    assert os.path.isfile(os.path.join(share, 'package.xml'))
    assert os.path.isfile(os.path.join(share, 'launch', 'transport.launch.py'))
    assert os.path.isfile(os.path.join(share, 'config', 'parameters.yaml'))
    assert os.path.isfile(os.path.join(share, 'config', 'scenarios', 'warehouse.yaml'))
    for name in ('warehouse_map.yaml', 'warehouse_floor.yaml', 'warehouse_floor.pgm'):
        assert os.path.isfile(os.path.join(share, 'config', 'maps', name)), name


def test_package_versions_match():
    import re
    from pathlib import Path
    repo = Path(__file__).resolve().parent.parent
    xml_version = re.search(r'<version>(.*)</version>', (repo / 'package.xml').read_text())[1]
    setup_version = re.search(r"version='(.*?)'", (repo / 'setup.py').read_text())[1]
    assert xml_version == setup_version


def test_rviz_config_is_installed_and_shows_what_the_nodes_publish():
    import yaml
    path = os.path.join(get_package_share_directory('coop_transport'), 'config', 'transport.rviz')
    config = yaml.safe_load(open(path))['Visualization Manager']
    topics = {d['Topic']['Value']: d['Topic'] for d in config['Displays'] if 'Topic' in d}
    # Published by the planner (cells, start, goal) and the simulator (walls,
    # footprint, object); the latched ones must be read transient local.
    assert set(topics) == {'/plan_markers', '/workspace_markers', '/footprint', '/object/odom'}
    for latched in ('/plan_markers', '/workspace_markers'):
        assert topics[latched]['Durability Policy'] == 'Transient Local'
    assert config['Global Options']['Fixed Frame'] == 'map'  # the frame_id default
