"""Particle and wall geometry: mesh input, mass properties, descriptors, shapes, drum."""
