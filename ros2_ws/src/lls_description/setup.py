"""ament_python package lls_description: the robot's design file and the geometry read from it."""
from setuptools import find_packages, setup

PACKAGE = 'lls_description'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', ['lls_description/robot.yaml', 'lls_description/motors.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='LLS runner team',
    maintainer_email='lls-runner@example.com',
    description="The LLS robot's one description: robot.yaml and its leg geometry.",
    license='Apache-2.0',
    tests_require=['pytest'],
)
