"""Domain errors raised by crud; the app maps them to HTTP responses in one place (main.py)."""

from __future__ import annotations


class CrudError(Exception):
    status_code = 400

    def __init__(self, detail: str) -> None:
        super().__init__(detail)
        self.detail = detail


class NotFoundError(CrudError):
    """Also what a user gets for something that exists but is not theirs: no existence leak."""

    status_code = 404


class ForbiddenError(CrudError):
    """The user can see the thing but may not change it."""

    status_code = 403


class ConflictError(CrudError):
    status_code = 409


class InvalidError(CrudError):
    status_code = 422


class CaptureLogError(CrudError):
    """The capture log did not decode; `code` and `offset` come from the codec (SPEC §5.1)."""

    status_code = 422

    def __init__(self, detail: str, *, code: str, offset: int) -> None:
        super().__init__(detail)
        self.code = code
        self.offset = offset


class CaptureTooLargeError(CaptureLogError):
    """A capture log longer than the longest capture the server accepts (crud/bounds.py): 413."""

    status_code = 413
