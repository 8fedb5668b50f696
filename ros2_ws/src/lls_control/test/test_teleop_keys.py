"""teleop_twist_keyboard's key map (ros-teleop/teleop_twist_keyboard, written out here from its README)."""
import pytest

from lls_control.teleop_keys import TeleopKeys


@pytest.mark.parametrize("key, x, th", [("i", 1, 0), ("o", 1, -1), ("j", 0, 1), ("l", 0, -1), ("u", 1, 1),
                                        (",", -1, 0), (".", -1, 1), ("m", -1, -1)])
def test_the_move_keys_give_its_directions(key, x, th):
    cmd = TeleopKeys(speed=1.0, turn=0.5).on_key(key)
    assert (cmd.linear_x, cmd.angular_z) == pytest.approx((x * 1.0, th * 0.5))


def test_speed_keys_scale_by_ten_percent_and_anything_else_stops():
    keys = TeleopKeys(speed=1.0, turn=0.5)
    keys.on_key("i")
    assert keys.on_key("q").linear_x == pytest.approx(1.1)           # both scales x1.1, still moving
    assert keys.on_key("x").linear_x == pytest.approx(1.1 * 0.9)     # the speed only
    assert keys.on_key("e").angular_z == 0.0 and keys.turn == pytest.approx(0.5 * 1.1 * 1.1)
    stop = keys.on_key("k")
    assert (stop.linear_x, stop.angular_z) == (0.0, 0.0)
    assert keys.on_key("\x03") is None                                  # Ctrl-C: quit
