"""Conventions shared by every role: quaternions and frames, tables, interfaces."""
