# kubectl apply -k deploy/k8s   (set the image with `kustomize edit set image`)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - configmap.yaml
  - registry.yaml
  - replicas.yaml
images:
  - name: roomcat
    newTag: 0.1.0
