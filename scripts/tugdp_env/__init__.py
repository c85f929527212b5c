"""Bootstrap of the tugdp environment (standard library only)."""
