"""Teams and their keys: creation (the token is returned once) and the bootstrap of the first team."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from .db import Database
from .migrate import upgrade
from .models import ApiKey, Team
from .problems import Problem
from .schemas import NewKeyOut, NewTeamOut, TeamOut
from .security import generate_key


def create_key(s: Session, team_id: str, name: str) -> NewKeyOut:
    """A new key for the team; the token is returned here once and only its hash is stored."""
    new = generate_key()
    row = ApiKey(team_id=team_id, name=name, prefix=new.prefix, hash=new.hash)
    s.add(row)
    s.flush()
    return NewKeyOut(id=row.id, name=row.name, prefix=row.prefix, created_at=row.created_at, token=new.token)


def create_team(s: Session, name: str, is_admin: bool = False) -> NewTeamOut:
    if s.scalars(select(Team).where(Team.name == name)).first() is not None:
        raise Problem(409, f"a team named {name!r} exists", type_="conflict")
    team = Team(name=name, is_admin=is_admin)
    s.add(team)
    s.flush()
    return NewTeamOut(team=TeamOut.model_validate(team, from_attributes=True), key=create_key(s, team.id, "first key"))


def bootstrap(database_url: str, team: str) -> NewTeamOut:
    """Migrate the store and create an administrator team with its first key."""
    upgrade(database_url)
    db = Database(database_url)
    try:
        with db.transaction() as s:
            return create_team(s, team, is_admin=True)
    finally:
        db.dispose()
