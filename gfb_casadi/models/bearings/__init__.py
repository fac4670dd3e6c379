"""Bearings: the one table type of linear coefficients (:mod:`.coefficients`) and the gas
foil bearing models (:mod:`.foil`)."""
