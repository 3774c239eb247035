"""Flight software of the D3 CubeSat: pure Python, talking to hardware only through interfaces."""
