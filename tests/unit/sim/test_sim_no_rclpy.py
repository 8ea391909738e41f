"""The simulator core never imports rclpy."""
import subprocess
import sys


def test_sim_core_imports_without_rclpy():
    # a fresh interpreter: other test modules of the session may import rclpy themselves
    code = ("import sys; import nerf_nav.sim, nerf_nav.sim.renderer, nerf_nav.sim.aerial, nerf_nav.sim.simulation; "
            "assert 'rclpy' not in sys.modules, 'rclpy imported by the sim core'; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
