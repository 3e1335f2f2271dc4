# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""ament_python package definition of apf_planner."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'apf_planner'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, f'{PACKAGE}.*']),  # not benchmarks/, test/
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml') + glob('config/*.rviz')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apf_planner maintainers',
    maintainer_email='maintainers@apf-planner.invalid',
    description='Hybrid artificial potential field planner (APF + navigation function).',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'planner_node = apf_planner.ros.main:main',
            'plan_path = apf_planner.offline.plan_path:main',
        ],
    },
)
