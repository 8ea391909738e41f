"""nerf package."""
