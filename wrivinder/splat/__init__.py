"""3D Gaussian Splatting on the CPU: projection, a compiled tile rasterizer, training, PLY I/O."""
