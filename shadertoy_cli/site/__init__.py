"""The site's JSON (API responses and exports): import to a shader folder and export back."""
