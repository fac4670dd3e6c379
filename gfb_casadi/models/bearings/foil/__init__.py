"""Gas foil bearing models: the Reynolds operators (:mod:`.reynolds`), the linear
(perturbation) approach of thesis 2.2 (:mod:`.static`), the nonlinear transient model of
thesis 2.1 (:mod:`.transient`) and the deformable ring of thesis 2.3 (:mod:`.ring`)."""
