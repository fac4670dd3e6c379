"""The `quasi_periodic` analysis: invariant tori of the unbalanced, parametrically excited
rotor (adapter :mod:`.model`, energy exchange :mod:`.energy`, records :mod:`.points`,
runner :mod:`.runner`)."""
