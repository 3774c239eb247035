"""Kind ``p2``: drag-modulated re-entry targeting with the D3 drag device (Omar & Bevilacqua 2019)."""
