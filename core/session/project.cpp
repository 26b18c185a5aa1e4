#include "core/session/project.h"

namespace ls {

Project projectFromSession(const Session& session, const std::string& face) {
    Project p;
    p.clip = session.clip().sources;
    p.modelPath = session.modelPath();
    p.modelId = session.bundle().id();
    p.face = face;
    p.seed = session.seed();
    p.track = session.state();
    return p;
}

Result<std::unique_ptr<Session>> openProject(const Project& project, Progress& progress) {
    LS_ASSIGN_OR_RETURN(auto bundle, ModelBundle::load(project.modelPath));
    if (!project.modelId.empty() && bundle->id() != project.modelId)
        return makeError(ErrorCode::Mismatch, project.modelPath + ": is model " + bundle->id() +
                                                  " but the project was made with model " +
                                                  project.modelId + "; choose that model file");
    SubProgress clipProgress(progress, 0, 40, 100);
    LS_ASSIGN_OR_RETURN(Clip clip, Clip::load(project.clip, clipProgress));
    auto sharedClip = std::make_shared<const Clip>(std::move(clip));
    SubProgress sessionProgress(progress, 40, 60, 100);
    LS_ASSIGN_OR_RETURN(auto session, Session::create(sharedClip, bundle, project.modelPath,
                                                      project.seed, sessionProgress));
    if (int(project.track.tokens.size()) != session->windowCount())
        return makeError(ErrorCode::Mismatch, "the project's track has " +
                                                  std::to_string(project.track.tokens.size()) +
                                                  " windows but its clip gives " +
                                                  std::to_string(session->windowCount()) +
                                                  " (did the audio file change?)");
    for (const TokenEntry& e : project.track.tokens)
        if (e.code >= bundle->config().vq.codebookSize)
            return makeError(ErrorCode::Mismatch,
                             "the project's track uses code " + std::to_string(e.code) +
                                 " but the model has " +
                                 std::to_string(bundle->config().vq.codebookSize) + " codes");
    LS_TRY(session->restore(project.track));
    // Windows saved before their first generation (-1) are derived now.
    if (!session->generated())
        LS_TRY(session->generate());
    return session;
}

}  // namespace ls
