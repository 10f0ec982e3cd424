"""Discovery shim: LeRobot imports the module named like this distribution.

Importing it registers everything lerobot-hdpl provides (see `lerobot_hdpl`).
"""

import lerobot_hdpl  # noqa: F401
