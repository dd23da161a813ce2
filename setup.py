"""ament_python package coop_transport: planner, robot and sim nodes."""
from glob import glob

from setuptools import setup

PACKAGE = 'coop_transport'

setup(
    name=PACKAGE,
    version='0.1.0',  # keep equal to package.xml
    packages=['transport_common', 'transport_common.ros', 'transport_planner', 'transport_robot',
              'transport_sim', 'transport_system', 'transport_fleet'],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.py')),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.rviz')),
        ('share/' + PACKAGE + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + PACKAGE + '/config/fleets', glob('config/fleets/*.yaml')),
        ('share/' + PACKAGE + '/config/maps',
         glob('config/maps/*.yaml') + glob('config/maps/*.pgm')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='coop_transport maintainers',
    maintainer_email='maintainers@coop-transport.invalid',
    description='Cooperative object transportation by mobile manipulators (planner, robots, sim).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'planner = transport_planner.planner_node:main',
            'robot = transport_robot.robot_node:main',
            'sim = transport_sim.sim_node:main',
        ],
    },
)
