"""Penalty contact of shell nodes, against rigid tools (tool.py) and against other shells
(ply.py), on one core shared by both:

- pairs.py     a contact pair's parameters: the float row (FR_*) and the integer codes (PC_*)
- laws.py      the normal law (penalty spring with stiffening, damping) and the friction law
- geometry.py  closest point on a triangle, offsets, barycentric weights, facet normals
- grid.py      the hashed uniform grid of facets and the candidate search around a node
- ranges.py    the entry state layout, the force loops' entry ranges and their race-free
               reductions, and the far-entry skip

The rigid tools' motion and the ties to them are in physics.rigid_tools.
"""
