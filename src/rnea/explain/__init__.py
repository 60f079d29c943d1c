"""The explain layer: showing what the kernel computes.

explain      one row's Newton–Euler quantities, term by term (``rnea explain``)
symbolic     the equations in closed form, with sympy (``rnea explain``'s symbolic form)
plot         plots of rnea tables (``rnea plot``)
"""
