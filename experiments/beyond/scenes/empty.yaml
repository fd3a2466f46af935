# No obstacles: the fold runs test the arm against itself only.
obstacles: []
