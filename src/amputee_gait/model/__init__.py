"""The body: anthropometry, the normal and prosthetic URDF builders, URDF validation and loading."""
