"""Guidance role: the commanded attitude quaternion for the ISS ascent (sections 1.3, 2.3.4, 2.4)."""
