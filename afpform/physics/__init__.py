"""Physics kernels: numba functions over flat arrays (elements, materials, loads).

Nothing in here imports the deck layer; kernels see arrays and scalars only.
"""
