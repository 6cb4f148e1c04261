"""Ares-I first-stage ascent models: pure Python physics and control, no FMI.

One subpackage per role (vehicle, guidance, controller, rcs; flex follows), plus
`common` for the conventions every role shares (quaternions, frames, tables,
interface declarations). Units are the reference's US customary units
(ft, slug, lbf, s, rad); see docs/conventions.md.
"""
