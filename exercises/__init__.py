"""What the course asks and how its hidden cases are drawn.

``cases`` draws random robots, configurations, rotations and coordinates from a seeded
``numpy.random.Generator``; ``families`` builds the notebook 06 robots whose singular sets are
known in closed form. The grader imports this package; a student's kernel never does.
"""
