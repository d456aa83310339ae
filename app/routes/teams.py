"""Teams, API keys and projects."""

from __future__ import annotations

from fastapi import APIRouter, Depends, Response
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from ..accounts import create_key, create_team
from ..deps import Caller, caller, session
from ..models import ApiKey, Project, Team, utcnow
from ..problems import Problem, not_found
from ..schemas import KeyIn, KeyOut, NewKeyOut, NewTeamOut, ProjectIn, ProjectOut, TeamIn, TeamOut

router = APIRouter(prefix="/v1", tags=["teams"])


@router.post("/teams", status_code=201, response_model=NewTeamOut, summary="Create a team and its first key (admin)")
def post_team(body: TeamIn, who: Caller = Depends(caller), s: Session = Depends(session)) -> NewTeamOut:
    if not who.is_admin:
        raise Problem(403, "only an administrator team's key can create teams", type_="forbidden")
    return create_team(s, body.name)


@router.get("/teams/me", response_model=TeamOut, summary="The caller's team")
def get_me(who: Caller = Depends(caller), s: Session = Depends(session)) -> TeamOut:
    return TeamOut.model_validate(s.get(Team, who.team_id), from_attributes=True)


@router.get("/keys", response_model=list[KeyOut], summary="The team's keys (prefixes only)")
def list_keys(who: Caller = Depends(caller), s: Session = Depends(session)) -> list[KeyOut]:
    rows = s.scalars(select(ApiKey).where(ApiKey.team_id == who.team_id).order_by(ApiKey.created_at)).all()
    return [KeyOut.model_validate(r, from_attributes=True) for r in rows]


@router.post("/keys", status_code=201, response_model=NewKeyOut, summary="Create a key (shown once)")
def post_key(body: KeyIn, who: Caller = Depends(caller), s: Session = Depends(session)) -> NewKeyOut:
    return create_key(s, who.team_id, body.name)


@router.delete("/keys/{key_id}", status_code=204, summary="Revoke a key (effective immediately)")
def revoke_key(key_id: str, who: Caller = Depends(caller), s: Session = Depends(session)) -> Response:
    row = s.get(ApiKey, key_id)
    if row is None or row.team_id != who.team_id:
        raise not_found("key")
    if row.revoked_at is None:
        row.revoked_at = utcnow()
    return Response(status_code=204)


@router.get("/projects", response_model=list[ProjectOut], summary="The team's projects")
def list_projects(who: Caller = Depends(caller), s: Session = Depends(session)) -> list[ProjectOut]:
    rows = s.scalars(select(Project).where(Project.team_id == who.team_id).order_by(Project.name)).all()
    return [ProjectOut.model_validate(r, from_attributes=True) for r in rows]


@router.post("/projects", status_code=201, response_model=ProjectOut, summary="Create a project")
def post_project(body: ProjectIn, who: Caller = Depends(caller), s: Session = Depends(session)) -> ProjectOut:
    if s.scalars(select(Project).where(Project.team_id == who.team_id, Project.name == body.name)).first():
        raise Problem(409, f"the team has a project named {body.name!r}", type_="conflict")
    row = Project(team_id=who.team_id, name=body.name, description=body.description)
    s.add(row)
    try:
        s.flush()
    except IntegrityError:
        raise Problem(409, f"the team has a project named {body.name!r}", type_="conflict") from None
    return ProjectOut.model_validate(row, from_attributes=True)


@router.get("/projects/{project_id}", response_model=ProjectOut, summary="One project")
def get_project(project_id: str, who: Caller = Depends(caller), s: Session = Depends(session)) -> ProjectOut:
    row = s.get(Project, project_id)
    if row is None or row.team_id != who.team_id:
        raise not_found("project")
    return ProjectOut.model_validate(row, from_attributes=True)
