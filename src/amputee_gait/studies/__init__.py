"""Studies over many designs: a geometry sweep re-optimising each geometry's knee (:mod:`.geometry_study`)."""
