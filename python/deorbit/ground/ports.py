"""Default loopback ports of the D3 ground station (standard library free, read by the CLI at start-up)."""

from __future__ import annotations

DEFAULT_HTTP_PORT = 8090
"""Yamcs web interface and HTTP API."""
DEFAULT_TM_PORT = 10015
"""UDP port where the ground station receives telemetry from the spacecraft."""
DEFAULT_TC_PORT = 10025
"""UDP port where the spacecraft receives telecommands (Yamcs sends them there)."""
INSTANCE = "d3"
"""The Yamcs instance of the D3 ground station."""
