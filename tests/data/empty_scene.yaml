# An empty scene: no obstacles.
[]
