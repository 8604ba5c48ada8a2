"""The shared core: small, dependency-light pieces that every room may import.

The rooms (``planners``, ``benchmark``, ``trajectory``, ``control``) never import each
other; what two of them would otherwise each re-implement lives here instead, once. This
package imports nothing from the rooms.
"""
