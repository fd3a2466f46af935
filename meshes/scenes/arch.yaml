# The "beyond" arch world: a non-convex gate in front of the KUKA LBR iiwa 14, decomposed
# into convex parts (CoACD) so that its opening stays open to the arm.
# arch.stl (scripts/make_obstacle.py): a Π gate, origin at the centre of its opening; the
# opening is 0.26 m wide (x) and 0.26 m high (z), the bars 0.05 m thick, the passage axis y
# (depth 0.06 m); outer size 0.36 x 0.06 x 0.31 m. Placed here, the opening spans
# x in [-0.13, 0.13], z in [0.17, 0.43] in the slab y in [0.52, 0.58]; an end-effector path
# along y at x = 0, z = 0.3 passes through it. The decomposition (about 3 parts, seconds) is
# cached on disk (see README, "Cache"). arch_hull.yaml is the same arch as one convex hull,
# which closes the opening. For example q = [1.633, 2.09, 0.31, 0.645, -0.433, -1.982, 1.739]
# puts the end effector at [0, 0.7, 0.3], through the opening, 60 mm clear of the parts but
# inside the hull (-44 mm). Units: metres and radians.
obstacles:
  - name: arch
    mesh: arch.stl
    decompose: true
    position: [0.0, 0.55, 0.3]
