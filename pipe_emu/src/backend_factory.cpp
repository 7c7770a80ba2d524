#include "backend_fused.hpp"
#include "backend_stagewise.hpp"

namespace trackgrasp::pipe_emu {

std::unique_ptr<Backend> make_backend(BackendKind kind, const PipeParams& params, int width,
                                      int height, int row_threads) {
  validate(params, width, height, "backend");
  if (kind == BackendKind::kFused)
    return std::make_unique<FusedBackend>(params, width, height, row_threads);
  return std::make_unique<StagewiseBackend>(kind, params, width, height);
}

}  // namespace trackgrasp::pipe_emu
