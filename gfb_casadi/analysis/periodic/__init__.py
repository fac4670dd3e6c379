"""Periodic analyses of the parametrically excited rotor (thesis 3.3, 4.3): the adapter
from the case's models to the engine (:mod:`.model`), one branch job (:mod:`.branch`),
the map's post-processing (:mod:`.map`), the two-parameter boundary (:mod:`.boundary`)
and the runners (:mod:`.runner`)."""
