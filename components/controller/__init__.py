"""Flight-controller role: attitude-error quaternion feedback (2.46-2.47), the NMP filters
(3.42-3.43, `filters`) and the laws for flight without roll control (4.24-4.31, 5.15), in `baseline`."""
