"""Flight-controller role: attitude-error quaternion feedback (2.46-2.47); NMP filters and the
roll-drift laws follow in their own issues."""
