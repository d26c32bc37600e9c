"""What a result is stored with (the lowest tier: imports nothing of evolve).

- ``atomicio``: files written whole or not at all, with the umask's permissions; plain JSON
- ``provenance``: package versions and source hashes of a result, and what changed since
- ``safejson``: what a run directory hands the reader, capped: size before reading, JSON nesting
- ``streams``: stdout and stderr, written so that a reader that has gone stops no command
"""
