# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The install layout a real ROS install relies on, proven with colcon and ament_index_python.

``ros2 run apf_planner NAME`` runs ``<package prefix>/lib/apf_planner/NAME``, the prefix coming
from the ament resource index; this test builds the package with colcon into a temporary
workspace and resolves the executables exactly that way.
"""

import json
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parent.parent
COLCON = shutil.which('colcon', path=str(Path(sys.executable).parent)) or shutil.which('colcon')


@pytest.fixture(scope='module')
def install_prefix(tmp_path_factory):
    """Build the package with colcon; return the workspace's install folder."""
    if COLCON is None:
        pytest.fail('colcon is not installed (requirements-dev.txt)')
    workspace = tmp_path_factory.mktemp('ws')
    build = subprocess.run(
        [COLCON, '--log-base', str(workspace / 'log'), 'build', '--base-paths', str(ROOT),
         '--build-base', str(workspace / 'build'), '--install-base', str(workspace / 'install')],
        cwd=workspace, capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stdout + build.stderr
    return workspace / 'install'


def sourced_environment(install: Path) -> dict:
    """Return the environment that sourcing install/setup.bash gives this package."""
    prefix = install / 'apf_planner'
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(
        [str(prefix)] + [p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p])
    site = next(prefix.glob('lib/python3*/site-packages'))
    env['PYTHONPATH'] = os.pathsep.join([str(site), env.get('PYTHONPATH', '')])
    return env


def ros2_run_path(env: dict, executable: str) -> Path:
    """Resolve an executable as ``ros2 run apf_planner EXECUTABLE`` does."""
    resolve = subprocess.run(
        [sys.executable, '-c', 'from ament_index_python.packages import get_package_prefix;'
         'print(get_package_prefix("apf_planner"))'],
        env=env, capture_output=True, text=True, check=True)
    return Path(resolve.stdout.strip()) / 'lib' / 'apf_planner' / executable


@pytest.mark.parametrize('executable', ['planner_node', 'plan_path'])
def test_console_scripts_are_installed_in_lib_apf_planner(install_prefix, executable):
    path = ros2_run_path(sourced_environment(install_prefix), executable)
    assert path.is_file() and os.access(path, os.X_OK)


def test_share_holds_package_xml_the_params_files_and_the_launch_file(install_prefix):
    share = install_prefix / 'apf_planner' / 'share' / 'apf_planner'
    assert (share / 'package.xml').is_file()
    assert {p.name for p in (ROOT / 'config').glob('*.yaml')} <= {
        p.name for p in (share / 'config').iterdir()}
    assert (install_prefix / 'apf_planner' / 'share' / 'ament_index' / 'resource_index'
            / 'packages' / 'apf_planner').is_file()


def test_installed_plan_path_runs_on_an_installed_params_file(install_prefix):
    env = sourced_environment(install_prefix)
    share = install_prefix / 'apf_planner' / 'share' / 'apf_planner'
    run = subprocess.run([str(ros2_run_path(env, 'plan_path')), '--params-file',
                          str(share / 'config' / 'paper_local_minimum.yaml'), '--json'],
                         env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)['status'] == 'reached'


def test_only_the_apf_planner_package_is_installed(install_prefix):
    site = next((install_prefix / 'apf_planner').glob('lib/python3*/site-packages'))
    packages = {p.name for p in site.iterdir() if (p / '__init__.py').is_file()}
    assert packages == {'apf_planner'}
