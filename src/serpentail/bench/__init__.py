"""``serpentail bench``: the speed of the statics, as ratios against baselines run alongside."""
