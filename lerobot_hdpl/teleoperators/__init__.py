"""Registered on import by lerobot_hdpl."""
