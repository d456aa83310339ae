"""Results pages for teams (server-rendered, Jinja2): ``router`` is included by app.main."""

from .views import router

__all__ = ["router"]
