"""File formats at the edge of the product: TOML in, HDF5, CSV and PNG out (formats.md)."""
