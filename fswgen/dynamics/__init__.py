"""Stage 2: the exact symbolic model and its IR (thesis §2.4, §3.3–3.4).

:mod:`.symbols` (the polynomial ring), :mod:`.newton_euler` (Khalil's recursion),
:mod:`.base_parameters` (regrouping, eq. 2.36–2.40 of Khalil), :mod:`.harmonic` (step 1's exact
harmonic form), :mod:`.model` (the IR and :func:`derive_model`), :mod:`.model_json` (its JSON),
:mod:`.cache` (the model cache), :mod:`.numeric` and :mod:`.compiled_sums` (numeric evaluation),
:mod:`.flexible` (flexible joints and motors, eq. 2.52–2.58).
"""
