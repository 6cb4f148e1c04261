"""The whole system for other tools: as an SSP package and as one FMU, built with the role FMUs."""
