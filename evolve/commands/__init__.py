"""What each command does and prints (imports :mod:`evolve.ga` and below).

- ``runs``: evolve run, resume, replay and show: what they do and print; the run lock taken
- ``evaluate``: evolve evaluate, the held-out test of a tuned gait
- ``frontier``: evolve frontier, where each gait stops working, family by family
- ``bench``: evolve bench, how fast the product is here
- ``replay``: a run's best genome stepped again and recorded
- ``summary``: what evolve show prints about a run directory
- ``plots``: every figure evolve draws
- ``tables``: text and markdown tables
"""
