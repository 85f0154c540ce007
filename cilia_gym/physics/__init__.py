"""Physical components, one module each, as plain numba kernels on arrays.

Every kernel *adds* its generalised force to ``force`` (the right-hand side of
``M(q) qdd = force``) and, when ``with_jacobian`` is true, its derivatives to
``dforce_dq`` and ``dforce_dv``. A scene that does not have a component never calls it.
"""
