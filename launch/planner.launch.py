# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Launch apf_planner with a params file (for a ROS 2 install; launch is not a PyPI wheel).

    ros2 launch apf_planner planner.launch.py
    ros2 launch apf_planner planner.launch.py namespace:=robot1 \
        params_file:=$(ros2 pkg prefix apf_planner)/share/apf_planner/config/paper_goal_far.yaml
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """Return the launch description: one planner_node with a params file."""
    share = get_package_share_directory('apf_planner')
    return LaunchDescription([
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'planner.yaml'),
                              description='ROS 2 params file of apf_planner'),
        DeclareLaunchArgument('namespace', default_value='',
                              description='Namespace of the node and its topics'),
        DeclareLaunchArgument('autostart', default_value='true',
                              description='Configure and activate at start-up'),
        Node(package='apf_planner', executable='planner_node', name='apf_planner',
             namespace=LaunchConfiguration('namespace'), output='screen',
             parameters=[LaunchConfiguration('params_file'),
                         {'autostart': LaunchConfiguration('autostart')}]),
    ])
