"""Model builder: meshes, selections and the assembled model of a deck."""
