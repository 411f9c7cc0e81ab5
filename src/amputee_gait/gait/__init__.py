"""What a walk is compared with: reference gait curves and gait-lab metrics."""
