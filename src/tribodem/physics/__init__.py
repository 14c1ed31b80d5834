"""Closed-form contact mechanics and the condenser charge model (SI units)."""
