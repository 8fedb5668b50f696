"""ament_python package lls_control: pure control laws + thin rclpy nodes."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'lls_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['data/*.csv', 'data/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LLS runner team',
    maintainer_email='lls-runner@example.com',
    description='Controllers of the LLS horizontal-plane runner (paper eqs. 1-4).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'contact_detector = lls_control.nodes.contact_detector_node:main',
            'leg_angle_planner = lls_control.nodes.leg_angle_planner_node:main',
            'crank_controller = lls_control.nodes.crank_controller_node:main',
            'swing_controller = lls_control.nodes.swing_controller_node:main',
            'controllers = lls_control.nodes.controllers_node:main',
            'leg_odometry = lls_control.nodes.leg_odometry_node:main',
            'path_follower = lls_control.nodes.path_follower_node:main',
            'teleop_keyboard = lls_control.nodes.teleop_keyboard_node:main',
        ],
    },
)
