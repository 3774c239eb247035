"""Ground segment of the D3 link: the telecommand encoder and the telemetry decoder."""
