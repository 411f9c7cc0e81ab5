"""Joint torque laws: PD tracking (eq. 4), the passive prosthesis mechanisms, the amputee controller."""
