"""The physics: foot contact (eq. 1-3), forward dynamics and integration, gait events, Pinocchio views."""
