#include "render/internal/ffmpeg_api.h"

#include "render/internal/shared_library.h"

namespace fibertwin::render::internal {

void load_ffmpeg() {
  // Thread-safe once: the first video of the process opens the libraries.
  static const bool loaded = [] {
    static const SharedLibrary avutil(FIBERTWIN_SONAME_AVUTIL, "libavutil57");
    static const SharedLibrary avcodec(FIBERTWIN_SONAME_AVCODEC, "libavcodec59");
    static const SharedLibrary avformat(FIBERTWIN_SONAME_AVFORMAT, "libavformat59");
    static const SharedLibrary swscale(FIBERTWIN_SONAME_SWSCALE, "libswscale6");
#define FIBERTWIN_AVUTIL_BIND(name) avutil.bind(render::name, #name);
#define FIBERTWIN_AVCODEC_BIND(name) avcodec.bind(render::name, #name);
#define FIBERTWIN_AVFORMAT_BIND(name) avformat.bind(render::name, #name);
#define FIBERTWIN_SWSCALE_BIND(name) swscale.bind(render::name, #name);
    FIBERTWIN_AVUTIL_FUNCTIONS(FIBERTWIN_AVUTIL_BIND)
    FIBERTWIN_AVCODEC_FUNCTIONS(FIBERTWIN_AVCODEC_BIND)
    FIBERTWIN_AVFORMAT_FUNCTIONS(FIBERTWIN_AVFORMAT_BIND)
    FIBERTWIN_SWSCALE_FUNCTIONS(FIBERTWIN_SWSCALE_BIND)
#undef FIBERTWIN_AVUTIL_BIND
#undef FIBERTWIN_AVCODEC_BIND
#undef FIBERTWIN_AVFORMAT_BIND
#undef FIBERTWIN_SWSCALE_BIND
    return true;
  }();
  (void)loaded;
}

}  // namespace fibertwin::render::internal
