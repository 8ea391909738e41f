"""The NeRF map core (docs/method.md sections 2-3; docs/nerf.md). No rclpy.

Modules: `model` (2.5-D terrain radiance field + volume renderer), `train`
(`TrainConfig`, `train_nerf`), `map` (`NerfMap`: file I/O, features Phi, rasters,
renders), `evaluate` (PSNR/SSIM/depth on held-out views), `capture` (capture I/O and
camera rays), `sfm` (pycolmap poses), `synthetic` (a test terrain and capture).
"""
