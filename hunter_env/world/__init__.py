"""The world the robot stands on: the ground, one interface for every kind of terrain, and the
MuJoCo model of the robot on it.

    ``ground``        the seam: a course's pieces, the geoms the model builds, the compiled
                      queries (height, distance along the course, normal) the task reads
    ``profile``       the paper's kind: straight segments (Fig 3's named courses)
    ``cross_slope``   segments that also tilt sideways
    ``stairs``        level treads and vertical risers, up and down
    ``rough``         a seeded heightfield of bumps over a base profile
    ``courses``       the named courses, and a course from any spec (``course=``)
    ``model``         the robot (assets/) on a course: the MjSpec, the contact, the timestep
"""
