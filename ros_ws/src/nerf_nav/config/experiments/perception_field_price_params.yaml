# Parameter overrides of the exploratory `field_price_map0` run (config/experiments/field_price_map0.yaml):
# the NeRF-spread stop-risk floor (perception_nerf_risk_params.yaml) at a price that makes the
# detour win. On generated_102_medium map 0 every recorded run a rock stopped still had a best
# path through the field on its last frame; keeping out needed each field cell to cost its median
# (about 3-4) plus a break-even premium of about 2-5 (docs/planning.md, "Where the held-out medium
# runs stop"), up to about 8.9. The floor at full share is set to 9, at that and below the
# lethal cost (10), once, from that table; not tuned.
stereo_costmap:
  ros__parameters:
    # image-contrast cost term: up to 6 cost units at full grey-level contrast
    w_contrast: 6.0
    # contrast >= 0.15 together with a step >= 0.3 x the lethal step makes a cell lethal
    contrast_lethal: 0.15
arc_selector:
  ros__parameters:
    # one command holds for one 2 s sensor period: cap the speed by the seen-clear distance
    sensor_period_s: 2.0
costmap_updater:
  ros__parameters:
    # stereo's lethal cells are costly, not walls, in the global map
    max_observed_cost: 9.9
    # the field-evidence floor: half-width 3 m (a 7 m window)
    field_evidence_radius_m: 3.0
    # the floor at full share [cost units]: the break-even field price, not the mean seen cost
    field_evidence_cost: 9.0
    # full floor at 10 % lethal marks
    field_evidence_share: 0.1
    # the share as a non-decreasing function of the NeRF's 5 m roughness, for every cell
    field_evidence_model: nerf_roughness
