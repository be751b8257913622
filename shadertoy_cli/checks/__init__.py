"""The site's own rules, checked before anything compiles: pure, shared by render and lint.

``rules`` holds the table of ST rules, one function each; ``analysis`` the views of a pass's
code they read; ``preprocessor`` which code the compiler sees; ``limits`` ANGLE's size and
depth limits.
"""
