"""Joint torque laws: PD tracking (eq. 4) and, for the prosthesis, passive mechanisms."""
