"""The paper's experiment (method.md section 8), no rclpy in the driver: specs and their
run grids (`spec`), one run or map build as a task (`runner`, `domains`), the sweep on Dask
distributed (`engine`, `sweep`), per-run rows and tables (`aggregate`) and their statistics
(`stats`)."""
