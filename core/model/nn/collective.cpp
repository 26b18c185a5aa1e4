#include "core/model/nn/collective.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/model/job.h"
#include "core/model/nn/modelstate.h"

namespace ls::nn {

namespace {

using Clock = std::chrono::steady_clock;

// The first line of an exception's text, without libtorch's backtrace.
std::string errorText(const std::exception& e) {
    std::string text;
    if (const auto* c = dynamic_cast<const c10::Error*>(&e))
        text = c->what_without_backtrace();
    else
        text = e.what();
    if (const size_t nl = text.find('\n'); nl != std::string::npos)
        text.resize(nl);
    return text;
}

// The words of the port-in-use error (Job::isPortInUse looks for them).
constexpr const char* kPortInUse = "the port is in use";

bool contains(const std::string& text, const char* what) {
    return text.find(what) != std::string::npos;
}

std::string hostName() {
    char name[256] = {};
    if (gethostname(name, sizeof(name) - 1) != 0)
        return "unknown host";
    return name;
}

bool isLoopback(const std::string& address) {
    return address.rfind("127.", 0) == 0;
}

// The first up, non-loopback IPv4 address of this machine ("" if none).
std::string firstExternalAddress() {
    ifaddrs* list = nullptr;
    if (getifaddrs(&list) != 0)
        return {};
    std::string found;
    for (ifaddrs* a = list; a && found.empty(); a = a->ifa_next) {
        if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET || !(a->ifa_flags & IFF_UP) ||
            (a->ifa_flags & IFF_LOOPBACK))
            continue;
        char text[INET_ADDRSTRLEN] = {};
        if (inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, text,
                      sizeof(text)))
            found = text;
    }
    freeifaddrs(list);
    return found;
}

// The address of the interface this machine would use to reach host:port (no packet is sent).
std::string routeTo(const std::string& host, int port) {
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found)
        return "127.0.0.1";
    std::string address = "127.0.0.1";
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd >= 0) {
        sockaddr_in local{};
        socklen_t length = sizeof(local);
        if (connect(fd, found->ai_addr, found->ai_addrlen) == 0 &&
            getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) == 0) {
            char text[INET_ADDRSTRLEN] = {};
            if (inet_ntop(AF_INET, &local.sin_addr, text, sizeof(text)))
                address = text;
        }
        close(fd);
    }
    freeaddrinfo(found);
    return address;
}

// The address of this machine's interface that reaches host:port (no packet is sent). A
// master named by a host name that resolves to a loopback address here (Debian maps its own
// host name to 127.0.1.1) means the job spans machines: then the first external interface.
std::string localAddressFor(const std::string& host, int port) {
    const std::string address = routeTo(host, port);
    if (isLoopback(address) && host != "localhost" && !isLoopback(host)) {
        const std::string external = firstExternalAddress();
        if (!external.empty())
            return external;
    }
    return address;
}

constexpr int64_t kControl = 3;  // loss share, cancel, out of time

std::string rankKey(int rank) {
    return "ls/rank/" + std::to_string(rank);
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g s", s);
    return text;
}

}  // namespace

struct Collective::Impl {
    c10::intrusive_ptr<c10d::TCPStore> store;
    c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
    double timeoutSeconds = 60;
};

Result<std::unique_ptr<Collective>> Collective::join(const WorldOptions& world) {
    const std::string master = world.masterHost + ":" + std::to_string(world.masterPort);
    if (world.size < 1 || world.rank < 0 || world.rank >= world.size)
        return makeError(ErrorCode::InvalidArgument, "rank " + std::to_string(world.rank) +
                                                         " is outside a world of " +
                                                         std::to_string(world.size));
    if (world.masterPort < 1 || world.masterPort > 65535)
        return makeError(ErrorCode::InvalidArgument,
                         master + ": the master's port must be in 1-65535");
    if (!(world.timeoutSeconds > 0))
        return makeError(ErrorCode::InvalidArgument, "the timeout must be positive");
    std::unique_ptr<Collective> c(new Collective());
    c->m_impl = std::make_unique<Impl>();
    c->m_rank = world.rank;
    c->m_size = world.size;
    c->m_impl->timeoutSeconds = world.timeoutSeconds;
    const auto timeout = std::chrono::milliseconds(int64_t(world.timeoutSeconds * 1000));
    const std::string me = "rank " + std::to_string(world.rank);

    c10d::TCPStoreOptions storeOptions;
    storeOptions.port = uint16_t(world.masterPort);
    storeOptions.isServer = world.rank == 0;
    storeOptions.waitWorkers = false;
    storeOptions.timeout = timeout;
    try {
        c->m_impl->store = c10::make_intrusive<c10d::TCPStore>(world.masterHost, storeOptions);
    } catch (const std::exception& e) {
        const std::string text = errorText(e);
        if (world.rank == 0 && (contains(text, "in use") || contains(text, "errno: 98")))
            return makeError(ErrorCode::Io, master + ": " + kPortInUse +
                                                " (another job or program holds it); choose "
                                                "another --master port");
        if (world.rank == 0)
            return makeError(ErrorCode::Io, me + " cannot host the job at " + master + ": " + text);
        return makeError(ErrorCode::Io, me + " cannot reach the job's master at " + master +
                                            " within " + seconds(world.timeoutSeconds) +
                                            " (is rank 0 running there?): " + text);
    }

    const std::string self = hostName() + ", pid " + std::to_string(getpid());
    std::vector<std::string> missing;
    try {
        c->m_impl->store->set(rankKey(world.rank), std::vector<uint8_t>(self.begin(), self.end()));
        const auto deadline = Clock::now() + timeout;
        for (;;) {
            missing.clear();
            for (int r = 0; r < world.size; ++r)
                if (!c->m_impl->store->check({rankKey(r)}))
                    missing.push_back(std::to_string(r));
            if (missing.empty() || Clock::now() > deadline)
                break;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        if (missing.empty())
            for (int r = 0; r < world.size; ++r) {
                const std::vector<uint8_t> v = c->m_impl->store->get(rankKey(r));
                c->m_hosts.emplace_back(v.begin(), v.end());
            }
    } catch (const std::exception& e) {
        return makeError(ErrorCode::Io,
                         me + ": lost the job's master at " + master + ": " + errorText(e));
    }
    if (!missing.empty()) {
        std::string list;
        for (const std::string& r : missing)
            list += (list.empty() ? "" : ", ") + r;
        return makeError(ErrorCode::Io, (missing.size() == 1 ? "rank " : "ranks ") + list +
                                            " did not join the job at " + master + " within " +
                                            seconds(world.timeoutSeconds));
    }

    try {
        auto options = c10d::ProcessGroupGloo::Options::create(timeout);
        options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(
            localAddressFor(world.masterHost, world.masterPort)));
        options->threads = 1;
        c->m_impl->group = c10::make_intrusive<c10d::ProcessGroupGloo>(c->m_impl->store, world.rank,
                                                                       world.size, options);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::Io,
                         me + " could not connect to the other ranks: " + errorText(e));
    }
    return c;
}

Collective::~Collective() = default;

std::string Collective::describeRank(int rank) const {
    std::string s = "rank " + std::to_string(rank);
    if (rank >= 0 && size_t(rank) < m_hosts.size())
        s += " (" + m_hosts[size_t(rank)] + ")";
    return s;
}

void Collective::fail(const std::exception& e, const std::string& during) const {
    const std::string text = errorText(e);
    std::string who;
    if (m_size == 2) {
        who = describeRank(1 - m_rank) + " stopped or cannot be reached";
    } else {
        who = "another rank stopped or cannot be reached (";
        for (int r = 0; r < m_size; ++r)
            if (r != m_rank)
                who += (r == (m_rank == 0 ? 1 : 0) ? "" : "; ") + describeRank(r);
        who += ")";
    }
    if (contains(text, "imed out") || contains(text, "imeout"))
        who += ": no answer within " + seconds(m_impl->timeoutSeconds);
    std::string where = describeRank(m_rank);
    if (!m_activity.empty())
        where += ", " + m_activity;
    throw CollectiveFailure(where + ", " + during + ": " + who + " [" + text + "]");
}

void Collective::allReduceSum(torch::Tensor& t) {
    std::vector<torch::Tensor> one{t};
    allReduceSum(one, "a batch-norm reduction");
}

void Collective::allReduceSum(std::vector<torch::Tensor>& tensors, const std::string& during) {
    const auto start = Clock::now();
    try {
        std::vector<c10::intrusive_ptr<c10d::Work>> pending;
        // One tensor per call: with several, Gloo sums them into each other (one per device).
        for (torch::Tensor& t : tensors) {
            std::vector<at::Tensor> one{t};
            pending.push_back(m_impl->group->allreduce(one));
            m_bytes += int64_t(t.nbytes());
            ++m_exchanges;
        }
        for (auto& work : pending)
            work->wait();
    } catch (const std::exception& e) {
        fail(e, during);
    }
    m_seconds += std::chrono::duration<double>(Clock::now() - start).count();
}

void Collective::broadcast(std::vector<torch::Tensor>& tensors, int root,
                           const std::string& during) {
    const auto start = Clock::now();
    try {
        c10d::BroadcastOptions options;
        options.rootRank = root;
        std::vector<c10::intrusive_ptr<c10d::Work>> pending;
        for (torch::Tensor& t : tensors) {
            std::vector<at::Tensor> one{t};
            pending.push_back(m_impl->group->broadcast(one, options));
            ++m_exchanges;
        }
        for (auto& work : pending)
            work->wait();
    } catch (const std::exception& e) {
        fail(e, during);
    }
    m_seconds += std::chrono::duration<double>(Clock::now() - start).count();
}

torch::Tensor Collective::allGather(const torch::Tensor& local, const std::string& during) {
    const auto start = Clock::now();
    std::vector<std::vector<at::Tensor>> outputs(1);
    for (int r = 0; r < m_size; ++r)
        outputs[0].push_back(torch::empty_like(local));
    std::vector<at::Tensor> inputs{local.contiguous()};
    try {
        ++m_exchanges;
        m_bytes += int64_t(local.nbytes()) * m_size;
        m_impl->group->allgather(outputs, inputs)->wait();
    } catch (const std::exception& e) {
        fail(e, during);
    }
    m_seconds += std::chrono::duration<double>(Clock::now() - start).count();
    return torch::cat(outputs[0], 0);
}

GradientSync::GradientSync(Collective& collective, std::vector<torch::Tensor> parameters,
                           int64_t bucketBytes)
    : m_collective(collective) {
    for (torch::Tensor& p : parameters)
        if (p.requires_grad())
            m_parameters.push_back(p);
    size_t first = 0;
    int64_t bytes = 0;
    for (size_t i = 0; i < m_parameters.size(); ++i) {
        const int64_t b = m_parameters[i].numel() * int64_t(sizeof(float));
        if (i > first && bytes + b > bucketBytes) {
            m_buckets.emplace_back(first, i);
            first = i;
            bytes = 0;
        }
        bytes += b;
    }
    m_buckets.emplace_back(first, m_parameters.size());
}

int64_t GradientSync::bytesPerStep() const {
    int64_t elements = kControl + int64_t(m_parameters.size());
    for (const torch::Tensor& p : m_parameters)
        elements += p.numel();
    return elements * int64_t(sizeof(float));
}

GradientSync::Agreed GradientSync::reduce(double lossShare, Requests requests,
                                          const std::string& during, const torch::Tensor& extra) {
    torch::NoGradGuard noGrad;
    const size_t n = m_parameters.size();
    const int64_t extras = extra.defined() ? extra.numel() : 0;
    // The last bucket carries [loss share, cancel, out of time, has-gradient flags, extra]
    // after its gradients.
    const int64_t control = kControl + int64_t(n) + extras;
    std::vector<torch::Tensor> flats;
    for (size_t b = 0; b < m_buckets.size(); ++b) {
        const auto [first, last] = m_buckets[b];
        int64_t elements = b + 1 == m_buckets.size() ? control : 0;
        for (size_t i = first; i < last; ++i)
            elements += m_parameters[i].numel();
        torch::Tensor flat = torch::empty({elements}, torch::kFloat32);
        int64_t offset = 0;
        for (size_t i = first; i < last; ++i) {
            const torch::Tensor& g = m_parameters[i].grad();
            torch::Tensor slot = flat.narrow(0, offset, m_parameters[i].numel());
            if (g.defined())
                slot.copy_(g.reshape({-1}));
            else
                slot.zero_();
            offset += m_parameters[i].numel();
        }
        if (b + 1 == m_buckets.size()) {
            float* c = flat.data_ptr<float>() + offset;
            c[0] = float(lossShare);
            c[1] = requests.cancel ? 1.0f : 0.0f;
            c[2] = requests.outOfTime ? 1.0f : 0.0f;
            for (size_t i = 0; i < n; ++i)
                c[kControl + i] = m_parameters[i].grad().defined() ? 1.0f : 0.0f;
            if (extras > 0)
                flat.narrow(0, offset + kControl + int64_t(n), extras)
                    .copy_(extra.reshape({-1}).to(torch::kFloat32));
        }
        flats.push_back(flat);
    }
    m_collective.allReduceSum(flats, during);
    const torch::Tensor& last = flats.back();
    const float* c = last.data_ptr<float>() + (last.numel() - control);
    Agreed agreed;
    agreed.loss = double(c[0]);
    agreed.stop.cancel = c[1] > 0;
    agreed.stop.outOfTime = c[2] > 0;
    if (extras > 0)
        agreed.extra = last.narrow(0, last.numel() - extras, extras).clone();
    for (size_t b = 0; b < m_buckets.size(); ++b) {
        int64_t offset = 0;
        for (size_t i = m_buckets[b].first; i < m_buckets[b].second; ++i) {
            torch::Tensor& p = m_parameters[i];
            if (c[kControl + i] > 0)
                p.mutable_grad() = flats[b].narrow(0, offset, p.numel()).view(p.sizes());
            offset += p.numel();
        }
    }
    return agreed;
}

void broadcastModule(Collective& collective, torch::nn::Module& module, int root,
                     const std::string& during) {
    torch::NoGradGuard noGrad;
    std::vector<torch::Tensor> tensors;
    for (auto& [name, t] : namedTensors(module))
        tensors.push_back(t);
    collective.broadcast(tensors, root, during);
}

}  // namespace ls::nn

namespace ls {

struct Job::Impl {
    std::unique_ptr<nn::Collective> collective;
};

Result<std::unique_ptr<Job>> Job::join(const WorldOptions& world) {
    std::unique_ptr<Job> job(new Job());
    job->m_impl = std::make_unique<Impl>();
    job->m_rank = world.rank;
    job->m_size = std::max(world.size, 1);
    if (world.size > 1) {
        LS_ASSIGN_OR_RETURN(job->m_impl->collective, nn::Collective::join(world));
    }
    return job;
}

Job::~Job() = default;

bool Job::isPortInUse(const Error& error) {
    return error.code == ErrorCode::Io && error.message.find(nn::kPortInUse) != std::string::npos;
}

Result<std::vector<std::string>> Job::allGather(const std::string& text,
                                                const std::string& during) {
    if (!m_impl->collective)
        return std::vector<std::string>{text};
    nn::Collective& c = *m_impl->collective;
    try {
        // Lengths first, then the texts padded to the longest.
        torch::Tensor length = torch::full({1}, int64_t(text.size()), torch::kLong);
        const torch::Tensor lengths = c.allGather(length, during);
        const int64_t longest = std::max<int64_t>(1, lengths.max().item<int64_t>());
        torch::Tensor bytes = torch::zeros({longest}, torch::kUInt8);
        std::memcpy(bytes.data_ptr<uint8_t>(), text.data(), text.size());
        const torch::Tensor all = c.allGather(bytes, during).view({c.size(), longest});
        std::vector<std::string> out;
        for (int r = 0; r < c.size(); ++r) {
            const auto* p = all[r].data_ptr<uint8_t>();
            out.emplace_back(reinterpret_cast<const char*>(p), size_t(lengths[r].item<int64_t>()));
        }
        return out;
    } catch (const nn::CollectiveFailure& failure) {
        return makeError(ErrorCode::Io, failure.what());
    }
}

}  // namespace ls
