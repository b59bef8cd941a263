"""agents layer.

Importing it first settles where numba caches the kernels defined here
(pathfollow.nav.jit_cache), before any of them is defined.
"""

from pathfollow.nav.jit_cache import configure

configure()
