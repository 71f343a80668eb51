#include "user_name.h"

#include <pwd.h>
#include <unistd.h>

namespace studio {

QString userName() {
  for (const char* var : {"USER", "LOGNAME"}) {
    const QString v = qEnvironmentVariable(var).trimmed();
    if (!v.isEmpty()) return v;
  }
  const uid_t uid = getuid();
  if (const passwd* pw = getpwuid(uid); pw && pw->pw_name && *pw->pw_name)
    return QString::fromLocal8Bit(pw->pw_name);
  return QStringLiteral("uid %1").arg(uid);
}

}  // namespace studio
