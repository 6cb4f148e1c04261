"""Flex-mode and sensor role: six bending modes driven by the gimbal thrust (2.56) and the IMU
measurements with local bending (2.57-2.58)."""
