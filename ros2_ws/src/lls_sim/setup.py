"""ament_python package lls_sim: MuJoCo / serial bridge and the rigid-body LLS analysis."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'lls_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LLS runner team',
    maintainer_email='lls-runner@example.com',
    description='Bridge (MuJoCo or serial board) and rigid-body LLS analysis of the horizontal-plane runner.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'bridge = lls_sim.nodes.bridge:main',
            'graph = lls_sim.nodes.graph:main',
            'supervisor = lls_sim.nodes.supervisor:main',
            'recorder = lls_sim.nodes.recorder:main',
            'robot_state = lls_sim.nodes.robot_state:main',
            'foxglove_bridge = lls_sim.nodes.foxglove_bridge:main',
            'board_emulator = lls_sim.board.emulator_cli:main',
            'board_pil = lls_sim.board.pil_cli:main',
            'plot_recording = lls_sim.recording.plot_recording:main',
            'lls_analysis = lls_sim.rigid_body.cli:main',
            'lls_sim_run = lls_sim.cli.sim_run:main',
        ],
    },
)
