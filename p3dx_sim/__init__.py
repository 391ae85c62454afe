"""Pymunk physics simulator of the Pioneer P3-DX, the V-REP stand-in of the workshop."""
