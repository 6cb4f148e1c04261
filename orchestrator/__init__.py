"""Orchestration of the Ares-I component set: wiring, the fixed-step master, scenarios, results, CLI."""
