#pragma once
// Who edits, as recorded in the workspace: $USER, else $LOGNAME, else the login name of the
// process's user id, else "uid N" (never "unknown": a workspace may be shared).
#include <QString>

namespace studio {
QString userName();
}
